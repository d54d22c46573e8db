/* Symbol visibility for libmorsim: everything is hidden unless marked. */
#ifndef MORSIM_EXPORT_H
#define MORSIM_EXPORT_H

#if defined(MORSIM_BUILDING_LIBRARY) && defined(__GNUC__)
#define MORSIM_EXTERN __attribute__((visibility("default")))
#else
#define MORSIM_EXTERN
#endif

#endif /* MORSIM_EXPORT_H */
