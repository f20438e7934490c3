#pragma once
// Runs the citylod executable (and other shell commands) in tests and captures its exit code,
// stdout and stderr.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace citylod::testing
{

struct CommandResult
{
    int exit_code = -1;
    std::string out;
    std::string err;
};

// A fresh directory under the system temp dir, removed when the object goes away.
class TempDir
{
public:
    TempDir()
    {
        std::random_device device;
        path_ =
            std::filesystem::temp_directory_path() / ("citylod-test-" + std::to_string(device()));
        std::filesystem::create_directories(path_);
    }
    ~TempDir()
    {
        std::error_code ignored;
        std::filesystem::remove_all(path_, ignored);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    [[nodiscard]] const std::filesystem::path& path() const { return path_; }
    [[nodiscard]] std::filesystem::path operator/(const std::string& name) const
    {
        return path_ / name;
    }

private:
    std::filesystem::path path_;
};

inline std::string read_text(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream buffer;
    buffer << in.rdbuf();
    return buffer.str();
}

inline void write_text(const std::filesystem::path& path, const std::string& text)
{
    std::ofstream out(path, std::ios::binary);
    out << text;
}

//! \p path in single quotes for a shell command line (test paths hold no quote).
inline std::string quoted(const std::filesystem::path& path)
{
    return "'" + path.string() + "'";
}

//! Runs \p command with /bin/sh; `out` holds its stdout and stderr together, `err` stays empty.
//! The output goes through a file, not a pipe: a command that leaves a child holding its stdout
//! (a browser's helper processes) would keep a pipe open after the command is done.
inline CommandResult shell(const std::string& command)
{
    const TempDir scratch;
    const auto out = scratch / "shell.txt";
    const int status = std::system((command + " >" + quoted(out) + " 2>&1").c_str());
    CommandResult result;
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    result.out = read_text(out);
    return result;
}

#ifdef CITYLOD_EXE
inline CommandResult run_command(const std::string& arguments, const TempDir& scratch)
{
    const auto out_path = scratch / "stdout.txt";
    const auto err_path = scratch / "stderr.txt";
    const std::string command = std::string(CITYLOD_EXE) + " " + arguments + " >" +
                                out_path.string() + " 2>" + err_path.string() + " </dev/null";
    const int status = std::system(command.c_str());
    CommandResult result;
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    result.out = read_text(out_path);
    result.err = read_text(err_path);
    std::filesystem::remove(out_path);
    std::filesystem::remove(err_path);
    return result;
}
#endif

inline std::size_t line_count(const std::string& text)
{
    std::size_t lines = 0;
    for (char c : text)
    {
        lines += c == '\n' ? 1U : 0U;
    }
    return lines + ((!text.empty() && text.back() != '\n') ? 1U : 0U);
}

}  // namespace citylod::testing
