#pragma once
// Progress of a city run: buildings done / total, input faces per second and the ETA (from the
// faces still to do). A bar rewritten in place on a terminal, refreshed every second; plain log
// lines every kLogInterval otherwise (CI, Slurm logs). Nothing below the info log level.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <thread>

#include "citylod/scheduler/run.h"

namespace citylod::scheduler::detail
{

class ProgressReporter
{
public:
    ProgressReporter(ProgressMode mode, std::size_t buildings, std::size_t faces);
    ~ProgressReporter();
    ProgressReporter(const ProgressReporter&) = delete;
    ProgressReporter& operator=(const ProgressReporter&) = delete;

    //! A building finished (or was taken from the journal); thread-safe.
    void done(std::size_t faces_estimate, bool failed);
    //! Clears the bar and stops the refresh; called before the summary is logged.
    void finish();

    static constexpr std::chrono::seconds kLogInterval{10};

private:
    void draw(bool final_line);
    void ticker();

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
