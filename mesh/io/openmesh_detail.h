// Internal: the OpenMesh PolyMesh type used by mesh/ (.cpp files only; never included by a public
// header) and the conversions between it and QuadMesh.
#pragma once
// gcc 12 (Release, -O3) reports -Wmaybe-uninitialized inside OpenMesh's own code: its property
// vectors grow by a default-constructed element (PropertyT<T>::push_back() pushes T()), and
// OpenMesh's VectorT (the points and normals, Vec3d) leaves its entries uninitialised on
// purpose. Off for OpenMesh's headers only, so that -Werror builds (HEXFLOW_WERROR) pass.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#include <string>

#include "mesh/quad_mesh.h"

namespace hexflow::io {

struct OmTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
  VertexAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::Status);
};
using OmMesh = OpenMesh::PolyMesh_ArrayKernelT<OmTraits>;

// Stops OpenMesh from printing (the library never prints).
void silence_openmesh();

// QuadMesh -> PolyMesh (vertex i is handle i, face q is handle q). Throws MeshError naming the
// quad when OpenMesh cannot add it (non-manifold edge or vertex, inconsistent orientation).
OmMesh to_openmesh(const QuadMesh& mesh, const std::string& source = "");
// PolyMesh -> QuadMesh. Throws MeshError naming the face when it is not a quad.
QuadMesh from_openmesh(const OmMesh& mesh, const std::string& source = "");

}  // namespace hexflow::io
