#ifndef RIG_JOINTS_H
#define RIG_JOINTS_H

/* The joint slots of the taught-data format: a plan's header carries this many acceleration
 * limits, the unused ones zero, whatever its joint count (docs/taught-data.md). */
#define RIG_TD_JOINT_SLOTS 8

/* The most joints this build's runtime, HALs, device record and taught-data reader handle, so
 * that every table is statically sized: a build option (CMake's RIG_JOINTS), 8 on the host
 * (every plan the format can carry), 6 on the Cortex-M image. A plan or device with more
 * joints is refused by the build that cannot hold them ("joint count out of range"). */
#ifndef RIG_MAX_JOINTS
#define RIG_MAX_JOINTS RIG_TD_JOINT_SLOTS
#endif

#if RIG_MAX_JOINTS < 1 || RIG_MAX_JOINTS > RIG_TD_JOINT_SLOTS
#error "RIG_MAX_JOINTS must be 1 to RIG_TD_JOINT_SLOTS (the taught-data format's 8 joints)"
#endif

#endif
