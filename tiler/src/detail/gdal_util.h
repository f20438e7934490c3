#pragma once
// GDAL plumbing of the tiler: driver registration and error capture. GDAL prints its errors to
// stderr by default; a library must not, so every GDAL call runs under a GdalErrorScope and the
// message travels in our Status instead.

#include <string>

namespace citylod::tiler::detail
{

//! Registers GDAL's drivers once per process (thread-safe).
void ensure_gdal_registered();

//! While alive, GDAL errors of this thread are silenced and kept; last_message() returns the
//! latest one (empty when GDAL said nothing).
class GdalErrorScope
{
public:
    GdalErrorScope();
    ~GdalErrorScope();
    GdalErrorScope(const GdalErrorScope&) = delete;
    GdalErrorScope& operator=(const GdalErrorScope&) = delete;

    [[nodiscard]] std::string last_message() const;
    //! " (GDAL: <message>)" or "" when GDAL said nothing.
    [[nodiscard]] std::string suffix() const;
};

}  // namespace citylod::tiler::detail
