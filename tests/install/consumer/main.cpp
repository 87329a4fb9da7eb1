// A program that uses only the installed package: reads a mesh, improves it with the combined
// pipeline (the default options of `hexflow improve`) and writes it. Usage: consumer IN OUT.
// Exit 0 when written; 1 when the result would have more inverted elements; 2 on bad input.
#include <hexflow/improve/pipeline.h>
#include <hexflow/mesh/io/mesh_io.h>
#include <hexflow/version.h>

#include <cstdio>

int main(int argc, char** argv) {
  using namespace hexflow;
  if (argc != 3) {
    std::fprintf(stderr, "usage: consumer IN OUT\n");
    return 2;
  }
  try {
    ReadOptions read;
    read.validation.fix_orientation = true;  // as hexflow improve reads its input
    ReadResult in = read_mesh(argv[1], read);
    const PipelineOptions options;  // defaults: mode combined, fallback, final smart pass
    const bool hex = in.kind == MeshKind::hex;
    const PipelineReport r = hex ? run_pipeline(in.hex, options) : run_pipeline(in.quad, options);
    if (r.after.inverted > r.before.inverted) return 1;
    if (hex) write_mesh(argv[2], in.hex);
    else write_mesh(argv[2], in.quad);
    std::printf("consumer (HexFlow %s): %s -> %s, selected %s, inverted %zu -> %zu\n",
                HEXFLOW_VERSION, argv[1], argv[2], r.selected.c_str(), r.before.inverted,
                r.after.inverted);
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 2;
  }
}
