#include "detail/gdal_util.h"

#include <mutex>

#include <cpl_error.h>
#include <gdal.h>

namespace citylod::tiler::detail
{

void ensure_gdal_registered()
{
    static std::once_flag once;
    std::call_once(once, [] { GDALAllRegister(); });
}

GdalErrorScope::GdalErrorScope()
{
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
}

GdalErrorScope::~GdalErrorScope()
{
    CPLPopErrorHandler();
}

std::string GdalErrorScope::last_message() const
{
    const char* message = CPLGetLastErrorMsg();
    std::string text = message == nullptr ? std::string() : std::string(message);
    // Keep the one-line promise of our errors.
    for (char& c : text)
    {
        if (c == '\n' || c == '\r')
        {
            c = ' ';
        }
    }
    return text;
}

std::string GdalErrorScope::suffix() const
{
    const std::string message = last_message();
    return message.empty() ? std::string() : " (GDAL: " + message + ")";
}

}  // namespace citylod::tiler::detail
