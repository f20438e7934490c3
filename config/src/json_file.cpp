#include "citylod/config/json_file.h"

#include <fstream>
#include <sstream>

namespace citylod::config
{

Result<nlohmann::json> read_json_file(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
    {
        return Status::error(Errc::io_error, path.string() + ": cannot open for reading");
    }
    std::ostringstream buffer;
    buffer << in.rdbuf();
    const std::string text = buffer.str();
    if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    {
        return Status::error(Errc::parse_error,
                             path.string() + ": empty file, expected a JSON object");
    }
    try
    {
        return nlohmann::json::parse(text);
    }
    catch (const nlohmann::json::parse_error& error)
    {
        // nlohmann reports a byte offset; users need the line and column of their editor.
        std::size_t line = 1;
        std::size_t column = 1;
        const std::size_t end = std::min<std::size_t>(error.byte, text.size());
        for (std::size_t i = 0; i + 1 < end; ++i)
        {
            if (text[i] == '\n')
            {
                ++line;
                column = 1;
            }
            else
            {
                ++column;
            }
        }
        return Status::error(Errc::parse_error, path.string() + ": line " + std::to_string(line) +
                                                    ", column " + std::to_string(column) +
                                                    ": invalid JSON");
    }
}

}  // namespace citylod::config
