// The run's progress output, driven by a fake clock into captured sinks: what is printed, when, and
// with which rate and ETA.

#include "detail/progress_reporter.h"

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace citylod::scheduler
{
namespace
{

using detail::ProgressOutput;
using detail::ProgressReporter;
using ProgressSeconds = std::chrono::seconds;

// A clock that moves only when the test says so, and what the reporter printed.
struct CapturedProgress
{
    std::chrono::steady_clock::time_point now{};
    std::string terminal;
    std::vector<std::string> lines;

    ProgressOutput output(bool is_terminal, bool quiet = false)
    {
        ProgressOutput out;
        out.now = [this] { return now; };
        out.terminal = [this](std::string_view text) { terminal += text; };
        out.log = [this](const std::string& line) { lines.push_back(line); };
        out.is_terminal = is_terminal;
        out.quiet = quiet;
        out.refresh_thread = false;
        return out;
    }
};

// The text after the last '\r': what a terminal shows once the bar was rewritten in place.
std::string visible_bar(const std::string& terminal)
{
    const auto last = terminal.rfind('\r');
    return last == std::string::npos ? terminal : terminal.substr(last + 1);
}

TEST(ProgressReporter, PlainLinesComeEveryIntervalWithRateAndEta)
{
    CapturedProgress captured;
    // 10 buildings of 100 000 faces each: 1e6 faces in all.
    ProgressReporter progress(ProgressMode::automatic, 10, 1'000'000, captured.output(false));
    captured.now += ProgressSeconds(4);
    progress.done(100'000, false);
    EXPECT_TRUE(captured.lines.empty()) << "before the first interval";

    captured.now += ProgressSeconds(6);  // t = 10 s, 2 buildings, 200 000 faces: 20 000 faces/s
    progress.done(100'000, false);
    ASSERT_EQ(captured.lines.size(), 1U);
    // 800 000 faces left at 20 000 faces/s: 40 s.
    EXPECT_EQ(captured.lines[0], "2/10 buildings, 20.0 kfaces/s, elapsed 0:00:10, ETA 0:00:40");

    captured.now += ProgressSeconds(5);  // t = 15 s: within the interval of the last line
    progress.done(100'000, true);
    EXPECT_EQ(captured.lines.size(), 1U);

    captured.now += ProgressSeconds(10);  // t = 25 s, 4 buildings, 400 000 faces: 16 000 faces/s
    progress.done(100'000, false);
    ASSERT_EQ(captured.lines.size(), 2U);
    // 600 000 left at 16 000 faces/s: 37.5 s, shown rounded.
    EXPECT_EQ(captured.lines[1],
              "4/10 buildings, 1 failed, 16.0 kfaces/s, elapsed 0:00:25, ETA 0:00:38");
    EXPECT_TRUE(captured.terminal.empty()) << "no bar when the output is not a terminal";
}

TEST(ProgressReporter, FinishPrintsAFinalLineOnce)
{
    CapturedProgress captured;
    {
        ProgressReporter progress(ProgressMode::log, 3, 3'000'000, captured.output(true));
        for (int k = 0; k < 3; ++k)
        {
            captured.now += ProgressSeconds(20);
            progress.done(1'000'000, false);
        }
        // The last building's line waits for finish(): one line for it, not two.
        ASSERT_EQ(captured.lines.size(), 2U);
        progress.finish();
        progress.finish();
    }  // the destructor finishes again: still one final line
    ASSERT_EQ(captured.lines.size(), 3U);
    EXPECT_EQ(captured.lines[2], "3/3 buildings, 50.0 kfaces/s, elapsed 0:01:00, ETA 0:00:00");
    EXPECT_TRUE(captured.terminal.empty()) << "ProgressMode::log wins over a terminal";
}

TEST(ProgressReporter, TerminalBarIsRewrittenInPlaceAndEndsWithANewline)
{
    CapturedProgress captured;
    ProgressReporter progress(ProgressMode::automatic, 4, 4'000, captured.output(true));
    captured.now += ProgressSeconds(1);
    progress.done(1'000, false);
    progress.refresh();
    captured.now += ProgressSeconds(1);
    progress.done(1'000, false);
    progress.refresh();
    EXPECT_EQ(captured.terminal.find('\n'), std::string::npos) << "one line until the end";
    EXPECT_EQ(std::count(captured.terminal.begin(), captured.terminal.end(), '\r'), 2);
    EXPECT_EQ(captured.terminal.front(), '\r');
    // t = 2 s, 2 000 faces: 1 000 faces/s, 2 000 left: 2 s.
    EXPECT_EQ(visible_bar(captured.terminal),
              "[###############...............] 2/4 buildings, 1.0 kfaces/s, ETA 0:00:02\033[K");

    progress.done(1'000, false);
    progress.done(1'000, false);
    progress.finish();
    ASSERT_FALSE(captured.terminal.empty());
    EXPECT_EQ(captured.terminal.back(), '\n');
    EXPECT_EQ(visible_bar(captured.terminal),
              "[##############################] 4/4 buildings, 2.0 kfaces/s, ETA 0:00:00\033[K\n");
    EXPECT_TRUE(captured.lines.empty()) << "no log lines under a bar";
    const std::size_t length = captured.terminal.size();
    progress.refresh();
    EXPECT_EQ(captured.terminal.size(), length) << "nothing is drawn after finish()";
}

TEST(ProgressReporter, QuietOrNonePrintsNothing)
{
    for (const bool is_terminal : {false, true})
    {
        CapturedProgress captured;
        {
            ProgressReporter progress(ProgressMode::automatic, 2, 200,
                                      captured.output(is_terminal, true));
            captured.now += ProgressSeconds(30);
            progress.done(100, false);
            progress.refresh();
            progress.done(100, true);
        }
        {
            ProgressReporter progress(ProgressMode::none, 2, 200, captured.output(is_terminal));
            captured.now += ProgressSeconds(30);
            progress.done(100, false);
            progress.refresh();
        }
        EXPECT_TRUE(captured.lines.empty()) << is_terminal;
        EXPECT_TRUE(captured.terminal.empty()) << is_terminal;
    }
}

TEST(ProgressReporter, CountsNeverExceedTheTotals)
{
    CapturedProgress bar;
    CapturedProgress plain;
    ProgressReporter on_bar(ProgressMode::bar, 2, 100, bar.output(true));
    ProgressReporter on_log(ProgressMode::log, 2, 100, plain.output(false));
    bar.now += ProgressSeconds(10);
    plain.now += ProgressSeconds(10);
    // More buildings and faces reported than announced (estimates can be low).
    for (int k = 0; k < 3; ++k)
    {
        on_bar.done(80, false);
        on_log.done(80, false);
    }
    on_bar.finish();
    on_log.finish();
    EXPECT_EQ(visible_bar(bar.terminal),
              "[##############################] 2/2 buildings, 0.0 kfaces/s, ETA 0:00:00\033[K\n");
    // The first building's line (10 s after the start), then the final one.
    ASSERT_EQ(plain.lines.size(), 2U);
    EXPECT_EQ(plain.lines.front(), "1/2 buildings, 0.0 kfaces/s, elapsed 0:00:10, ETA 0:00:03");
    EXPECT_EQ(plain.lines.back(), "2/2 buildings, 0.0 kfaces/s, elapsed 0:00:10, ETA 0:00:00");
}

}  // namespace
}  // namespace citylod::scheduler
