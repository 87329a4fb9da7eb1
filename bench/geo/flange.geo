// A flange: a disk with a hub, a bore and a ring of six bolt holes (OpenCASCADE).
SetFactory("OpenCASCADE");
Cylinder(1) = {0, 0, 0, 0, 0, 0.5, 3.0};
Cylinder(2) = {0, 0, 0.5, 0, 0, 1.2, 1.6};
BooleanUnion(3) = { Volume{1}; Delete; }{ Volume{2}; Delete; };
Cylinder(4) = {0, 0, -0.1, 0, 0, 2.0, 0.9};
holes[] = {};
For i In {0:5}
  holes[] += newv;
  Cylinder(newv) = {2.3 * Cos(i * Pi / 3), 2.3 * Sin(i * Pi / 3), -0.1, 0, 0, 0.8, 0.3};
EndFor
BooleanDifference(20) = { Volume{3}; Delete; }{ Volume{4, holes[]}; Delete; };
Mesh.CharacteristicLengthMax = 0.8;
