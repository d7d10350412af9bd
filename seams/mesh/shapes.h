#pragma once
// Generated meshes: the built-in default model, test shapes and benchmark inputs.
// All are manifold, consistently oriented counter-clockwise (outward normals for
// closed shapes), with no duplicate vertices.
#include "seams/mesh/mesh.h"

namespace mesh {

TriMesh make_tetrahedron();
TriMesh make_cube(int subdivisions = 1);               // [-1,1]^3, each face an n x n grid of quads
TriMesh make_uv_sphere(int rings, int segments);       // unit sphere, poles are single vertices
TriMesh make_icosphere(int subdivisions);              // unit sphere, 20 * 4^n faces
TriMesh make_torus(int rings, int segments, double R = 1.0, double r = 0.35);
// Genus-g surface: g tori fused in a row (g >= 1), closed.
TriMesh make_multi_torus(int genus, int resolution = 24);
// Disk in the plane z = 0, radius 1, rings x segments, triangulated; holes > 0 punches
// that many round holes (a planar domain with holes + 1 boundary loops).
TriMesh make_disk(int rings, int segments, int holes = 0);
// Regular grid on [0,1]^2 with nx x ny quads (2 triangles each), heights z = height(x, y).
TriMesh make_grid(int nx, int ny, double bump_amplitude = 0.0, int bump_frequency = 3);
TriMesh make_open_cylinder(int rings, int segments, double height = 2.0);  // radius 1, both ends open
TriMesh make_open_cone(int rings, int segments, double height = 1.0);      // apex + open base circle
// Hemisphere (open at the equator) with about 2 * rings * segments faces.
TriMesh make_hemisphere(int rings, int segments);
// The built-in default model: a closed genus-0 "star" (a sphere with six sharp horns),
// the kind of shape whose distortion spanning-tree seams remove.
TriMesh make_spiky_sphere(int subdivisions = 4);
// A UV sphere of about `faces` triangles (2 x rings x segments, segments = rings + 1) whose
// radius carries bumps: 1 + amplitude sin(frequency theta) sin(frequency phi), the
// benchmark model of a scanned surface with many small features.
TriMesh make_bumpy_sphere(int faces, double amplitude = 0.08, int frequency = 12);
// Two meshes as one, vertices and faces appended.
TriMesh concatenate(const TriMesh& a, const TriMesh& b);

}  // namespace mesh
