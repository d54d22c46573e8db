/* Triangle meshes from Wavefront OBJ files, read by tinyobjloader
 * (Debian's libtinyobjloader-dev, compiled in from its header: no runtime
 * dependency). C interface to C++ code, like the rest of cxx/. */
#ifndef MORSIM_CXX_OBJMESH_H
#define MORSIM_CXX_OBJMESH_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct morsim__mesh {
  double *vertices;     /* x, y, z each */
  int n_vertices;
  unsigned *triangles;  /* 3 indices into vertices each */
  int n_triangles;
} morsim__mesh;

/* Is OBJ reading built in (MORSIM_OBJ)? */
int morsim__obj_supported(void);

/* Reads every shape of the file as one mesh (faces of more than three
 * sides become triangles), each vertex scaled by `scale` (NULL: 1). 0 and
 * `out` filled (free it with morsim__mesh_free), or -1 with a message in
 * `err`: the file cannot be read, is not OBJ, has no triangle, or holds
 * more than `max_triangles`, a coordinate that is not finite or an index
 * out of range. */
int morsim__mesh_load_obj(const char *path, const double scale[3], int max_triangles,
                          morsim__mesh *out, char *err, size_t errlen);
void morsim__mesh_free(morsim__mesh *m);

#ifdef __cplusplus
}
#endif

#endif
