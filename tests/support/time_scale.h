// Time bounds in tests, scaled to the build: under ASan code runs several
// times slower, under TSan more still, so a bound that an optimised build
// meets with room (a cancel honoured within 50 ms) is multiplied by
// kTimeScale. Measured in the ASan+UBSan tree: a 50 ms cancel bound came
// in at 145 ms, a 300 ms deadline's worker was free after 1150 ms.
#ifndef CIRCUMPLEX_TESTS_SUPPORT_TIME_SCALE_H_
#define CIRCUMPLEX_TESTS_SUPPORT_TIME_SCALE_H_

#if defined(__SANITIZE_ADDRESS__)
#define CIRCUMPLEX_TEST_UNDER_ASAN 1
#endif
#if defined(__SANITIZE_THREAD__)
#define CIRCUMPLEX_TEST_UNDER_TSAN 1
#endif
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CIRCUMPLEX_TEST_UNDER_ASAN 1
#endif
#if __has_feature(thread_sanitizer)
#define CIRCUMPLEX_TEST_UNDER_TSAN 1
#endif
#endif

namespace circumplex::testing {

#if defined(CIRCUMPLEX_TEST_UNDER_TSAN)
inline constexpr double kTimeScale = 20.0;
inline constexpr bool kUnderSanitizer = true;
#elif defined(CIRCUMPLEX_TEST_UNDER_ASAN)
inline constexpr double kTimeScale = 10.0;
inline constexpr bool kUnderSanitizer = true;
#else
inline constexpr double kTimeScale = 1.0;
inline constexpr bool kUnderSanitizer = false;
#endif

#if defined(CIRCUMPLEX_TEST_UNDER_ASAN)
inline constexpr bool kUnderAsan = true;
#else
inline constexpr bool kUnderAsan = false;
#endif

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_SUPPORT_TIME_SCALE_H_
