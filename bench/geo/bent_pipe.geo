// A bent pipe: an annulus swept along a quarter circle, with straight ends (OpenCASCADE).
SetFactory("OpenCASCADE");
R = 1.0;  r = 0.6;  bend = 4.0;  L = 3.0;
Disk(1) = {0, 0, 0, R};
Disk(2) = {0, 0, 0, r};
BooleanDifference(3) = { Surface{1}; Delete; }{ Surface{2}; Delete; };
Rotate {{0, 1, 0}, {0, 0, 0}, Pi/2} { Surface{3}; }
out1[] = Extrude {L, 0, 0} { Surface{3}; };
out2[] = Extrude {{0, 0, 1}, {L, bend, 0}, Pi/2} { Surface{out1[0]}; };
out3[] = Extrude {0, L, 0} { Surface{out2[0]}; };
BooleanUnion(100) = { Volume{out1[1]}; Delete; }{ Volume{out2[1], out3[1]}; Delete; };
Mesh.CharacteristicLengthMax = 0.8;
