// A square whose Transfinite Curve counts cannot be mapped: with --keep and --scheme map,
// meshc says so and names the gmsh entities.
Point(1) = {0, 0, 0, 0.2};
Point(2) = {1, 0, 0, 0.2};
Point(3) = {1, 1, 0, 0.2};
Point(4) = {0, 1, 0, 0.2};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve {1} = 5;
Transfinite Curve {3} = 7;
Transfinite Curve {2, 4} = 4;
