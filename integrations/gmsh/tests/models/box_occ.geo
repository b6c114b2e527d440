// A 3D surface model from the OpenCASCADE kernel: a block with a cylindrical hole through it
// beside a cube. Planar faces (two with a circular hole), and the hole's cylindrical face,
// whose seam gmsh walks twice, left to gmsh.
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 3, 2, 1};
Cylinder(2) = {1.5, 1, -0.5, 0, 0, 2, 0.5};
BooleanDifference(3) = { Volume{1}; Delete; }{ Volume{2}; Delete; };
Box(4) = {4, 0, 0, 2, 2, 2};
Mesh.MeshSizeMax = 0.25;
