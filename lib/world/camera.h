/* MORSE's CameraFP: the viewer's camera every MORSE scene has, placed by
 * the builder's Environment (set_camera_location / _rotation / _clip /
 * _focal_length) and reached through the `simulation` services
 * set_camarafp_* / get_camarafp_* (MORSE reference §3.1). morsim is
 * headless: the camera draws nothing, it only holds what those services
 * read and write, its pose, clip distances and projection matrix. */
#ifndef MORSIM_WORLD_CAMERA_H
#define MORSIM_WORLD_CAMERA_H

/* MORSE's defaults (src/morse/builder/environment.py) and Blender's for
 * what MORSE leaves alone. */
#define MORSIM__CAMERA_LOCATION {5.0, -5.0, 5.0}
#define MORSIM__CAMERA_ROTATION {0.7854, 0.0, 0.7854} /* Euler XYZ, radians */
#define MORSIM__CAMERA_CLIP_START 0.1
#define MORSIM__CAMERA_CLIP_END 100.0
#define MORSIM__CAMERA_FOCAL_LENGTH 20.0 /* mm */
#define MORSIM__CAMERA_SENSOR_WIDTH 32.0 /* mm, Blender's default, sensor fit AUTO */
/* The view's aspect ratio: MORSE's Environment sets the render resolution
 * to 800 x 600, which the game engine frames the camera with. */
#define MORSIM__CAMERA_ASPECT (800.0 / 600.0)

typedef struct morsim__camera {
  double p[3];
  double R[9];        /* world rotation, row-major */
  double start_p[3];  /* the pose reset_objects goes back to */
  double start_R[9];
  double lens;        /* focal length, mm */
  double near, far;   /* clip distances, m */
  double proj[16];    /* row-major; used while proj_set */
  int proj_set;       /* set_camarafp_projection_matrix; a far clip change drops it */
} morsim__camera;

/* MORSE's default camera. */
void morsim__camera_default(morsim__camera *c);
/* The configured pose (scene file): also the one reset_objects restores. */
void morsim__camera_place(morsim__camera *c, const double p[3], const double euler[3]);
/* Blender's Euler XYZ to a rotation matrix, R = Rz * Ry * Rx, computed as
 * mathutils does it (the same products in the same order). */
void morsim__camera_euler_to_R(const double euler[3], double R[9]);
/* The projection matrix, row-major: the one set, or else Blender's
 * perspective matrix for the lens, sensor, clip and aspect above (the
 * game engine's frustum, as glFrustum writes it). */
void morsim__camera_projection(const morsim__camera *c, double m[16]);
/* The world transform, row-major: [R | p] over [0 0 0 1]. */
void morsim__camera_transform(const morsim__camera *c, double m[16]);

#endif
