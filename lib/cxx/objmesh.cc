#include "cxx/objmesh.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#ifdef MORSIM_HAVE_OBJ
#define TINYOBJLOADER_IMPLEMENTATION
#define TINYOBJLOADER_USE_DOUBLE
#include <tiny_obj_loader.h>
#endif

extern "C" {

int morsim__obj_supported(void) {
#ifdef MORSIM_HAVE_OBJ
  return 1;
#else
  return 0;
#endif
}

void morsim__mesh_free(morsim__mesh *m) {
  if (!m) return;
  std::free(m->vertices);
  std::free(m->triangles);
  m->vertices = nullptr;
  m->triangles = nullptr;
  m->n_vertices = m->n_triangles = 0;
}

int morsim__mesh_load_obj(const char *path, const double scale[3], int max_triangles,
                          morsim__mesh *out, char *err, size_t errlen) {
  *out = morsim__mesh{nullptr, 0, nullptr, 0};
#ifndef MORSIM_HAVE_OBJ
  (void)scale;
  (void)max_triangles;
  std::snprintf(err, errlen, "cannot read mesh '%s': this morsim was built without OBJ meshes "
                "(MORSIM_OBJ)", path);
  return -1;
#else
  try {
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = false;
    config.mtl_search_path = "";  // materials are not needed: geometry only
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(path, config)) {
      std::string e = reader.Error();
      while (!e.empty() && (e.back() == '\n' || e.back() == '\r')) e.pop_back();
      std::snprintf(err, errlen, "cannot read mesh '%s': %s", path,
                    e.empty() ? "not an OBJ file" : e.c_str());
      return -1;
    }
    const tinyobj::attrib_t &attrib = reader.GetAttrib();
    size_t nv = attrib.vertices.size() / 3, nt = 0;
    for (const tinyobj::shape_t &s : reader.GetShapes()) nt += s.mesh.indices.size() / 3;
    if (nt == 0) {
      std::snprintf(err, errlen, "mesh '%s' has no triangle", path);
      return -1;
    }
    if (nt > (size_t)max_triangles || nv > (size_t)3 * max_triangles) {
      std::snprintf(err, errlen, "mesh '%s' has more than %d triangles", path, max_triangles);
      return -1;
    }
    double *v = static_cast<double *>(std::malloc(sizeof(double) * 3 * nv));
    unsigned *t = static_cast<unsigned *>(std::malloc(sizeof(unsigned) * 3 * nt));
    if (!v || !t) {
      std::free(v);
      std::free(t);
      std::snprintf(err, errlen, "out of memory for mesh '%s'", path);
      return -1;
    }
    for (size_t i = 0; i < 3 * nv; i++) {
      v[i] = attrib.vertices[i] * (scale ? scale[i % 3] : 1.0);
      if (!std::isfinite(v[i])) {
        std::free(v);
        std::free(t);
        std::snprintf(err, errlen, "mesh '%s': a vertex coordinate is not a finite number", path);
        return -1;
      }
    }
    size_t k = 0;
    for (const tinyobj::shape_t &s : reader.GetShapes()) {
      // Faces are triangles once triangulated: three indices each.
      for (size_t i = 0; i + 2 < s.mesh.indices.size(); i += 3)
        for (int j = 0; j < 3; j++) {
          int idx = s.mesh.indices[i + j].vertex_index;
          if (idx < 0 || (size_t)idx >= nv) {
            std::free(v);
            std::free(t);
            std::snprintf(err, errlen, "mesh '%s': a face names a vertex that does not exist",
                          path);
            return -1;
          }
          t[k++] = (unsigned)idx;
        }
    }
    *out = morsim__mesh{v, (int)nv, t, (int)(k / 3)};
    return 0;
  } catch (const std::exception &e) {
    std::snprintf(err, errlen, "cannot read mesh '%s': %s", path, e.what());
    return -1;
  }
#endif
}

}  // extern "C"
