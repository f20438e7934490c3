#include "citylod/core/status.h"

namespace citylod
{

const char* to_string(Errc code)
{
    switch (code)
    {
        case Errc::ok:
            return "ok";
        case Errc::io_error:
            return "io_error";
        case Errc::unknown_format:
            return "unknown_format";
        case Errc::parse_error:
            return "parse_error";
        case Errc::empty_mesh:
            return "empty_mesh";
        case Errc::invalid_geometry:
            return "invalid_geometry";
        case Errc::not_triangle_mesh:
            return "not_triangle_mesh";
        case Errc::non_manifold:
            return "non_manifold";
        case Errc::bad_params:
            return "bad_params";
        case Errc::cancelled:
            return "cancelled";
    }
    return "unknown";
}

}  // namespace citylod
