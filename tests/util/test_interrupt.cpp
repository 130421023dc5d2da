// A request to stop long work (kinefit/interrupt.hpp) and where it takes effect (Progress).
#include <csignal>
#include <sstream>

#include "kinefit/interrupt.hpp"
#include "util/progress.hpp"
#include "test_support.hpp"

namespace kinefit::internal {
namespace {

class InterruptTest : public ::testing::Test {
 protected:
  void SetUp() override { clearStopRequest(); }
  void TearDown() override { clearStopRequest(); }
};

TEST_F(InterruptTest, NoRequestNoStop) {
  EXPECT_EQ(stopRequested(), 0);
  EXPECT_NO_THROW(throwIfStopRequested());
}

TEST_F(InterruptTest, TheFirstRequestsSignalIsKept) {
  requestStop(SIGTERM);
  requestStop(SIGINT);
  EXPECT_EQ(stopRequested(), SIGTERM);
  try {
    throwIfStopRequested();
    FAIL() << "no Interrupted thrown";
  } catch (const Interrupted& e) {
    EXPECT_EQ(e.signal(), SIGTERM);
    EXPECT_STREQ(e.what(), "stopped by SIGTERM");
  }
  clearStopRequest();
  EXPECT_EQ(stopRequested(), 0);
}

TEST_F(InterruptTest, ProgressUpdatesThrowAfterAStopEvenWhenQuiet) {
  std::ostringstream log;
  for (const bool quiet : {true, false}) {
    Progress progress("fit", 10, quiet, log);
    EXPECT_NO_THROW(progress.update(1));
    requestStop(SIGINT);
    EXPECT_THROW(progress.update(2), Interrupted) << "quiet " << quiet;
    clearStopRequest();
  }
}

TEST_F(InterruptTest, AStopIsNotAKinefitError) {
  // A batch reports a kinefit::Error as one input's failure and carries on; a stop must not be one.
  requestStop(SIGINT);
  bool caught_as_error = false;
  try {
    throwIfStopRequested();
  } catch (const Error&) {
    caught_as_error = true;
  } catch (const Interrupted&) {
  }
  EXPECT_FALSE(caught_as_error);
}

TEST(SignalNameTest, NamesTheStopSignals) {
  EXPECT_EQ(signalName(SIGINT), "SIGINT");
  EXPECT_EQ(signalName(SIGTERM), "SIGTERM");
  EXPECT_EQ(signalName(SIGHUP), "signal " + std::to_string(SIGHUP));
}

}  // namespace
}  // namespace kinefit::internal
