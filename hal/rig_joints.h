#ifndef RIG_JOINTS_H
#define RIG_JOINTS_H

/* The most joints one plan or one device can have. Fixed so that every table in the
 * runtime is statically sized. */
#define RIG_MAX_JOINTS 8

#endif
