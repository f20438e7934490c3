#include "detail/progress_reporter.h"

#include <algorithm>
#include <cstdio>
#include <string>
#include <unistd.h>
#include <utility>

#include <spdlog/spdlog.h>

namespace citylod::scheduler::detail
{
namespace
{

std::string clock_text(double seconds)
{
    if (!(seconds >= 0.0) || seconds > 359999.0)
    {
        return "--:--:--";
    }
    const auto total = static_cast<long long>(seconds + 0.5);
    char text[48];
    std::snprintf(text, sizeof(text), "%lld:%02lld:%02lld", total / 3600, (total / 60) % 60,
                  total % 60);
    return text;
}

std::string rate_text(double faces_per_second)
{
    char text[32];
    if (faces_per_second >= 1e6)
    {
        std::snprintf(text, sizeof(text), "%.2f Mfaces/s", faces_per_second / 1e6);
    }
    else
    {
        std::snprintf(text, sizeof(text), "%.1f kfaces/s", faces_per_second / 1e3);
    }
    return text;
}

}  // namespace

ProgressOutput ProgressOutput::standard()
{
    ProgressOutput output;
    output.now = [] { return std::chrono::steady_clock::now(); };
    output.terminal = [](std::string_view text)
    {
        std::fwrite(text.data(), 1, text.size(), stderr);
        std::fflush(stderr);
    };
    output.log = [](const std::string& line) { spdlog::info("{}", line); };
    output.is_terminal = isatty(fileno(stderr)) != 0;
    output.quiet = spdlog::get_level() > spdlog::level::info;
    return output;
}

ProgressReporter::ProgressReporter(ProgressMode mode, std::size_t buildings, std::size_t faces,
                                   ProgressOutput output)
    : output_(std::move(output)),
      mode_(mode),
      buildings_total_(buildings),
      faces_total_(faces),
      start_(output_.now()),
      last_log_(start_)
{
    if (mode_ == ProgressMode::automatic)
    {
        mode_ = output_.is_terminal ? ProgressMode::bar : ProgressMode::log;
    }
    if (output_.quiet)
    {
        mode_ = ProgressMode::none;
    }
    if (mode_ == ProgressMode::bar && output_.refresh_thread)
    {
        thread_ = std::thread([this] { ticker(); });
    }
}

ProgressReporter::~ProgressReporter()
{
    finish();
}

void ProgressReporter::done(std::size_t faces_estimate, bool failed)
{
    const std::lock_guard lock(mutex_);
    ++buildings_done_;
    faces_done_ += faces_estimate;
    failed_ += failed ? 1U : 0U;
    // The last building's line is finish()'s.
    if (mode_ == ProgressMode::log && buildings_done_ < buildings_total_)
    {
        const auto now = output_.now();
        if (now - last_log_ >= kLogInterval)
        {
            last_log_ = now;
            draw(false);
        }
    }
}

void ProgressReporter::refresh()
{
    const std::lock_guard lock(mutex_);
    if (!stop_ && mode_ == ProgressMode::bar)
    {
        draw(false);
    }
}

void ProgressReporter::finish()
{
    {
        const std::lock_guard lock(mutex_);
        if (stop_)
        {
            return;
        }
        stop_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable())
    {
        thread_.join();
    }
    const std::lock_guard lock(mutex_);
    if (mode_ != ProgressMode::none && (buildings_total_ > 0 || shown_))
    {
        draw(true);
    }
}

void ProgressReporter::ticker()
{
    std::unique_lock lock(mutex_);
    while (!stop_)
    {
        draw(false);
        wake_.wait_for(lock, std::chrono::seconds(1));
    }
}

// Called with mutex_ held.
void ProgressReporter::draw(bool final_line)
{
    const std::size_t done = std::min(buildings_done_, buildings_total_);
    const std::size_t faces_done = std::min(faces_done_, faces_total_);
    const double elapsed = std::chrono::duration<double>(output_.now() - start_).count();
    const double rate = elapsed > 0.0 ? static_cast<double>(faces_done) / elapsed : 0.0;
    const double left = static_cast<double>(faces_total_ - faces_done);
    const double eta = left == 0.0 ? 0.0 : rate > 0.0 ? left / rate : -1.0;
    const std::string failures =
        failed_ > 0 ? ", " + std::to_string(failed_) + " failed" : std::string();
    if (mode_ == ProgressMode::bar)
    {
        constexpr std::size_t kWidth = 30;
        const std::size_t filled = buildings_total_ > 0 ? done * kWidth / buildings_total_ : kWidth;
        std::string bar(filled, '#');
        bar.resize(kWidth, '.');
        char text[256];
        std::snprintf(text, sizeof(text), "\r[%s] %zu/%zu buildings%s, %s, ETA %s\033[K%s",
                      bar.c_str(), done, buildings_total_, failures.c_str(),
                      rate_text(rate).c_str(), clock_text(eta).c_str(), final_line ? "\n" : "");
        output_.terminal(text);
        shown_ = true;
    }
    else if (mode_ == ProgressMode::log)
    {
        output_.log(std::to_string(done) + "/" + std::to_string(buildings_total_) + " buildings" +
                    failures + ", " + rate_text(rate) + ", elapsed " + clock_text(elapsed) +
                    ", ETA " + clock_text(eta));
    }
}

}  // namespace citylod::scheduler::detail
