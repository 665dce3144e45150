// A temporary file's path of this test's own: ctest runs each test case in its own process and
// several at once (-j), so a fixed name under TempDir() would be shared between them.
#pragma once

#include <unistd.h>

#include <string>

#include <gtest/gtest.h>

namespace ntrfc::test {

/// TempDir()/<suite>.<test>.<pid>.<name>, with the characters of parameterised names made safe.
inline std::string temp_path(const std::string& name) {
  const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string who = t ? std::string(t->test_suite_name()) + "." + t->name() : "no_test";
  for (char& c : who)
    if (c == '/' || c == ' ') c = '_';
  return ::testing::TempDir() + who + "." + std::to_string(static_cast<long>(::getpid())) + "." + name;
}

}  // namespace ntrfc::test
