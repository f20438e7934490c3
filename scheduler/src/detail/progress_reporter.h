#pragma once
// Progress of a city run: buildings done / total, input faces per second and the ETA (from the
// faces still to do). A bar rewritten in place on a terminal, refreshed every second and ended with
// a newline; plain log lines every kLogInterval otherwise (CI, Slurm logs), and a last one when the
// run ends. Nothing below the info log level.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

#include "citylod/scheduler/run.h"

namespace citylod::scheduler::detail
{

//! Where the progress goes and what time it is. standard() is the process's: the bar on stderr,
//! the lines through spdlog, the steady clock, a refresh thread. Tests replace the clock and the
//! sinks to check what is printed at which time.
struct ProgressOutput
{
    std::function<std::chrono::steady_clock::time_point()> now;
    std::function<void(std::string_view)> terminal;  //!< raw bar text, with its '\r' and escapes
    std::function<void(const std::string&)> log;     //!< one log line, no newline
    bool is_terminal = false;    //!< what ProgressMode::automatic chooses the bar for
    bool quiet = false;          //!< log level above info: print nothing
    bool refresh_thread = true;  //!< redraw the bar every second (else only on refresh())

    [[nodiscard]] static ProgressOutput standard();
};

class ProgressReporter
{
public:
    ProgressReporter(ProgressMode mode, std::size_t buildings, std::size_t faces,
                     ProgressOutput output = ProgressOutput::standard());
    ~ProgressReporter();
    ProgressReporter(const ProgressReporter&) = delete;
    ProgressReporter& operator=(const ProgressReporter&) = delete;

    //! A building finished (or was taken from the journal); thread-safe. Counts beyond the totals
    //! given at construction are shown as the totals.
    void done(std::size_t faces_estimate, bool failed);
    //! Redraws the bar now (what the refresh thread does every second); thread-safe.
    void refresh();
    //! Draws the final state (the bar then a newline, or a last log line) and stops the refresh;
    //! called before the summary is logged. Later calls do nothing.
    void finish();

    static constexpr std::chrono::seconds kLogInterval{10};

private:
    void draw(bool final_line);
    void ticker();

    ProgressOutput output_;
    ProgressMode mode_;
    std::size_t buildings_total_;
    std::size_t faces_total_;
    std::size_t buildings_done_ = 0;
    std::size_t faces_done_ = 0;
    std::size_t failed_ = 0;
    std::chrono::steady_clock::time_point start_;
    std::chrono::steady_clock::time_point last_log_;
    bool shown_ = false;
    bool stop_ = false;
    std::mutex mutex_;
    std::condition_variable wake_;
    std::thread thread_;
};

}  // namespace citylod::scheduler::detail
