// Minimal checks for the header unit tests: every failed check prints file:line and the values,
// and the test's exit code is the number of failures.
#ifndef LIGGGHTS_SINTER_TEST_CHECK_H
#define LIGGGHTS_SINTER_TEST_CHECK_H

#include <cmath>
#include <cstdio>
#include <string>

namespace check {
inline int &failures() { static int n = 0; return n; }
inline int &passes() { static int n = 0; return n; }

inline void record(bool ok, const char *file, int line, const std::string &what)
{
  if (ok) { ++passes(); return; }
  ++failures();
  std::printf("FAIL %s:%d: %s\n", file, line, what.c_str());
}

inline bool close(double a, double b, double rel, double abs_tol)
{
  return std::isfinite(a) && std::isfinite(b) && std::fabs(a - b) <= abs_tol + rel * std::fabs(b);
}

inline std::string values(double a, double b)
{
  char buf[128];
  std::snprintf(buf, sizeof(buf), " (got %.17g, expected %.17g)", a, b);
  return buf;
}

inline int report(const char *name)
{
  std::printf("%s: %d passed, %d failed\n", name, passes(), failures());
  return failures() > 0 ? 1 : 0;
}
}  // namespace check

#define CHECK(cond) check::record((cond), __FILE__, __LINE__, #cond)
#define CHECK_CLOSE(a, b, rel) check::record(check::close((a), (b), (rel), 0.0), __FILE__, __LINE__, \
                                             std::string(#a " ~ " #b) + check::values((a), (b)))
#define CHECK_NEAR(a, b, rel, abs_tol) check::record(check::close((a), (b), (rel), (abs_tol)), __FILE__, __LINE__, \
                                                     std::string(#a " ~ " #b) + check::values((a), (b)))
#define CHECK_CONTAINS(text, part) check::record(std::string(text).find(part) != std::string::npos, __FILE__, \
                                                 __LINE__, std::string("'") + std::string(text) + "' contains '" + part + "'")

#endif
