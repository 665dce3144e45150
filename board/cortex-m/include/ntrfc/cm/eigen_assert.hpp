// Force-included (-include) in every translation unit of the Cortex-M images, before Eigen:
// Eigen's asserts go to the firmware's failure handler instead of the C library's assert()
// (whose message path pulls in fprintf and malloc). They stay on in release builds: NDEBUG
// turns off Eigen's default assert, not this one.
#pragma once

extern "C" [[noreturn]] void ntrfc_cm_assert_failed(const char* expr, const char* file, int line);

#if defined(NTRFC_CM_EIGEN_ASSERTS_OFF)  // for measuring what the checks cost; not a shipped build
#define eigen_assert(x) static_cast<void>(0)
#else
#define eigen_assert(x) \
  ((x) ? static_cast<void>(0) : ::ntrfc_cm_assert_failed("eigen_assert(" #x ")", __FILE__, __LINE__))
#endif
