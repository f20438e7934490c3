#include "detail/progress_reporter.h"

#include <cstdio>
#include <string>
#include <unistd.h>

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

ProgressReporter::ProgressReporter(ProgressMode mode, std::size_t buildings, std::size_t faces)
    : mode_(mode),
      buildings_total_(buildings),
      faces_total_(faces),
      start_(std::chrono::steady_clock::now()),
      last_log_(start_)
{
    if (mode_ == ProgressMode::automatic)
    {
        mode_ = isatty(fileno(stderr)) != 0 ? ProgressMode::bar : ProgressMode::log;
    }
    if (spdlog::get_level() > spdlog::level::info)
    {
        mode_ = ProgressMode::none;
    }
    if (mode_ == ProgressMode::bar)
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
    if (mode_ == ProgressMode::log)
    {
        const auto now = std::chrono::steady_clock::now();
        if (now - last_log_ >= kLogInterval || buildings_done_ == buildings_total_)
        {
            last_log_ = now;
            draw(false);
        }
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
    if (mode_ == ProgressMode::bar && shown_)
    {
        std::fprintf(stderr, "\r\033[K");
        std::fflush(stderr);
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
void ProgressReporter::draw(bool)
{
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double rate = elapsed > 0.0 ? static_cast<double>(faces_done_) / elapsed : 0.0;
    const double left =
        faces_total_ > faces_done_ ? static_cast<double>(faces_total_ - faces_done_) : 0.0;
    const double eta = rate > 0.0 ? left / rate : -1.0;
    const std::string failures =
        failed_ > 0 ? ", " + std::to_string(failed_) + " failed" : std::string();
    if (mode_ == ProgressMode::bar)
    {
        constexpr int kWidth = 30;
        const double fraction = buildings_total_ > 0 ? static_cast<double>(buildings_done_) /
                                                           static_cast<double>(buildings_total_)
                                                     : 1.0;
        const int filled = static_cast<int>(fraction * kWidth);
        std::string bar(static_cast<std::size_t>(filled), '#');
        bar.resize(kWidth, '.');
        std::fprintf(stderr, "\r[%s] %zu/%zu buildings%s, %s, ETA %s\033[K", bar.c_str(),
                     buildings_done_, buildings_total_, failures.c_str(), rate_text(rate).c_str(),
                     clock_text(eta).c_str());
        std::fflush(stderr);
        shown_ = true;
    }
    else if (mode_ == ProgressMode::log)
    {
        spdlog::info("{}/{} buildings{}, {}, elapsed {}, ETA {}", buildings_done_, buildings_total_,
                     failures, rate_text(rate), clock_text(elapsed), clock_text(eta));
    }
}

}  // namespace citylod::scheduler::detail
