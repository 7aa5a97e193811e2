SetFactory("OpenCASCADE");
Box(1) = {0,0,0,1,1,1};
Box(2) = {0,0,1,1,1,1};
Cylinder(3) = {2,0,0, 0,0,1, 0.5};
BooleanFragments{ Volume{1,2}; Delete; }{}
Transfinite Curve{:} = 2;
Transfinite Surface{Surface In BoundingBox{-0.1,-0.1,-0.1,1.1,1.1,1.1}};
Recombine Surface{Surface In BoundingBox{-0.1,-0.1,-0.1,1.1,1.1,1.1}};
Transfinite Volume{1};
Recombine Volume{1};
Extrude {0,0,0.5} { Surface{Surface In BoundingBox{1.4,-0.6,0.9,2.6,0.6,1.1}}; Layers{2}; Recombine; }
Mesh.MeshSizeMax = 1.0;
