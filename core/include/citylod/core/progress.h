#pragma once
//! \file progress.h
//! Progress reporting and cancellation for long stages (the observer of OpenMesh's decimater,
//! minimal).

#include <cstddef>
#include <functional>
#include <string_view>

namespace citylod
{

struct Progress
{
    //! Called with the stage name ("filter", "segment", "collapse") and the fraction of that stage
    //! done, in [0, 1]. Returning false cancels: the stage stops in a consistent state and returns
    //! Errc::cancelled.
    std::function<bool(std::string_view stage, double fraction)> report;
    std::size_t every_n_collapses = 10'000;  //!< how often the collapse reports (cost control)

    [[nodiscard]] bool notify(std::string_view stage, double fraction) const
    {
        return !report || report(stage, fraction);
    }
};

}  // namespace citylod
