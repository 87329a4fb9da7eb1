// A torus with a step: a torus cut by a box and fused with a half torus of a larger tube
// (OpenCASCADE).
SetFactory("OpenCASCADE");
Torus(1) = {0, 0, 0, 3.0, 0.8};
Box(2) = {-5, 0, -2, 10, 5, 4};
BooleanDifference(3) = { Volume{1}; Delete; }{ Volume{2}; };
Torus(4) = {0, 0, 0, 3.0, 1.0};
BooleanIntersection(5) = { Volume{4}; Delete; }{ Volume{2}; Delete; };
BooleanUnion(6) = { Volume{3}; Delete; }{ Volume{5}; Delete; };
Mesh.CharacteristicLengthMax = 0.9;
