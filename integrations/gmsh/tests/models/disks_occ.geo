// Loops with fewer than four usable vertices, from the OpenCASCADE kernel: a disk bounded by
// one circle, and the union of two overlapping disks (its two vertices are reflex). Under
// `--scheme map` meshc puts their corners on mesh nodes, and the bridge splits the circles there.
SetFactory("OpenCASCADE");
Disk(1) = {0, 0, 0, 1};
Disk(2) = {3, 0, 0, 0.8};
Disk(3) = {4, 0, 0, 0.8};
BooleanUnion(4) = { Surface{2}; Delete; }{ Surface{3}; Delete; };
Mesh.MeshSizeMax = 0.15;
