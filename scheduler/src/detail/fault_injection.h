#pragma once
// Deterministic crash points for crash-resume tests and for reproducing a crash report:
// CITYLOD_FAULT_KILL=<point>:<n> (point: read, simplify or write) makes the process SIGKILL itself
// the n-th time it reaches that point, as a power cut or the OOM killer would.
// CITYLOD_FAULT_FAIL=segment:<building id> makes that building's segmentation fail.

#include <optional>
#include <string>
#include <string_view>

namespace citylod::scheduler::detail
{

enum class FaultPoint
{
    read,      //!< a building's input has been extracted from the city, nothing written yet
    simplify,  //!< just before the core simplifies a building
    write,     //!< a building's output file is in place, its journal entry not yet written
};

struct FaultKill
{
    FaultPoint point = FaultPoint::read;
    long occurrence = 1;
};

//! Parses a CITYLOD_FAULT_KILL value; nullopt (and \p error set) when it is malformed.
[[nodiscard]] std::optional<FaultKill> parse_fault_kill(std::string_view text, std::string* error);

//! Kills the process with SIGKILL when CITYLOD_FAULT_KILL names \p point and this is its n-th
//! occurrence in the process (counted over all threads); a no-op when it is not set.
void fault_point(FaultPoint point);

//! Whether CITYLOD_FAULT_FAIL=segment:<id> names \p building_id: that building's simplification
//! is then made to fail as a refused segmentation does (invalid_geometry), so that the plain GH
//! fallback runs on an input it can simplify. False when the variable is not set.
[[nodiscard]] bool segment_fault(std::string_view building_id);

}  // namespace citylod::scheduler::detail
