// Progress lines (src/progress.hpp).
#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <memory>
#include <sstream>
#include <string>

#include "util/progress.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

// Points stderr at a pseudo-terminal while alive, so that isatty(STDERR_FILENO) is true.
class StderrOnATerminal {
 public:
  StderrOnATerminal() {
    master_ = posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0) return;
    const char* name = ptsname(master_);
    if (!name) return;
    slave_ = open(name, O_RDWR | O_NOCTTY);
    if (slave_ < 0) return;
    saved_stderr_ = dup(STDERR_FILENO);
    if (saved_stderr_ >= 0 && dup2(slave_, STDERR_FILENO) >= 0) ok_ = isatty(STDERR_FILENO);
  }
  ~StderrOnATerminal() {
    if (saved_stderr_ >= 0) {
      dup2(saved_stderr_, STDERR_FILENO);
      close(saved_stderr_);
    }
    if (slave_ >= 0) close(slave_);
    if (master_ >= 0) close(master_);
  }
  bool ok() const { return ok_; }

 private:
  int master_ = -1, slave_ = -1, saved_stderr_ = -1;
  bool ok_ = false;
};

// Points stderr at /dev/null while alive, so that isatty(STDERR_FILENO) is false whatever runs the
// tests (the terminal case is the test below).
class StderrNotATerminal {
 public:
  StderrNotATerminal() {
    null_ = open("/dev/null", O_WRONLY);
    saved_stderr_ = dup(STDERR_FILENO);
    if (null_ >= 0 && saved_stderr_ >= 0) dup2(null_, STDERR_FILENO);
  }
  ~StderrNotATerminal() {
    if (saved_stderr_ >= 0) {
      dup2(saved_stderr_, STDERR_FILENO);
      close(saved_stderr_);
    }
    if (null_ >= 0) close(null_);
  }

 private:
  int null_ = -1, saved_stderr_ = -1;
};

TEST(ProgressTest, QuietPrintsNothing) {
  std::ostringstream out;
  Progress progress("fit", 3, /*quiet=*/true, out);
  for (int i = 1; i <= 3; ++i) progress.update(i);
  progress.finish();
  EXPECT_EQ(out.str(), "");
}

TEST(ProgressTest, FinishPrintsOneLineWithTheFrameCount) {
  std::ostringstream out;
  std::unique_ptr<Progress> made;
  {
    StderrNotATerminal plain;
    made = std::make_unique<Progress>("fit", 3, /*quiet=*/false, out);
  }
  Progress& progress = *made;
  progress.update(1);  // within the first 2 s of a non-terminal stream: no line yet
  progress.finish();
  const std::string text = out.str();
  EXPECT_NE(text.find("3/3 frames"), std::string::npos) << text;
  EXPECT_EQ(text.rfind("fit: ", 0), 0u) << "starts with the label: " << text;
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << text;
  EXPECT_EQ(text.find('\n'), text.size() - 1) << "exactly one line: " << text;
  EXPECT_EQ(text.find('\r'), std::string::npos) << "a string stream is not a terminal: " << text;
  EXPECT_EQ(text.find('\033'), std::string::npos) << "no escape codes in a string stream: " << text;
}

TEST(ProgressTest, ElapsedSecondsIsSmallAndNonNegative) {
  std::ostringstream out;
  Progress progress("fit", 3, false, out);
  EXPECT_GE(progress.elapsedSeconds(), 0.0);
  EXPECT_LT(progress.elapsedSeconds(), 60.0);
}

TEST(ProgressTest, OutputToAStringStreamIsPlainLinesEvenWhenStderrIsATerminal) {
  // Only the real stderr may get terminal control sequences: a caller's stream (a file, a
  // string stream) must get plain lines even when stderr is a terminal.
  std::string text;
  {
    StderrOnATerminal terminal;
    if (!terminal.ok()) GTEST_SKIP() << "no pseudo-terminal available";
    std::ostringstream out;
    Progress progress("fit", 3, false, out);
    progress.finish();
    text = out.str();
  }
  EXPECT_NE(text.find("3/3 frames"), std::string::npos) << text;
  EXPECT_EQ(text.find('\r'), std::string::npos) << "terminal control in a string stream: " << text;
  EXPECT_EQ(text.find('\033'), std::string::npos) << "terminal control in a string stream: " << text;
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
}

}  // namespace
}  // namespace kinefit::internal
