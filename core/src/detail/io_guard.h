#pragma once
// The I/O entry points never let an exception escape: allocation failures (a huge declared count)
// and library exceptions become a Status naming the file.

#include <exception>
#include <new>
#include <string_view>

#include "citylod/core/status.h"

#include "detail/io_text.h"

namespace citylod::detail
{

template <class Function>
auto guarded(std::string_view name, Function&& function) -> decltype(function())
{
    try
    {
        return function();
    }
    catch (const std::bad_alloc&)
    {
        return Status::error(Errc::io_error, in_file(name, "out of memory"));
    }
    catch (const std::exception& e)
    {
        return Status::error(Errc::io_error, in_file(name, e.what()));
    }
}

}  // namespace citylod::detail
