#pragma once
// Validates JSON files against a JSON Schema (draft 2020-12) with python3-jsonschema, a real
// validator (scripts/bootstrap.sh installs it). Tests skip when it is missing rather than pass.

#include <cstdlib>
#include <filesystem>
#include <string>
#include <sys/wait.h>
#include <vector>

#include "cli_runner.h"

namespace citylod::testing
{

struct SchemaCheck
{
    bool available = false;  // python3 with jsonschema was found
    bool valid = false;
    std::string output;  // one line per violation: file, instance path, message
};

inline SchemaCheck validate_with_json_schema(const std::filesystem::path& schema,
                                             const std::vector<std::filesystem::path>& instances)
{
    TempDir scratch;
    const auto script = scratch / "validate.py";
    write_text(script,
               "import json, sys\n"
               "try:\n"
               "    import jsonschema\n"
               "except ImportError:\n"
               "    sys.exit(77)\n"
               "schema = json.load(open(sys.argv[1]))\n"
               "cls = jsonschema.validators.validator_for(schema)\n"
               "cls.check_schema(schema)\n"
               "validator = cls(schema)\n"
               "bad = 0\n"
               "for name in sys.argv[2:]:\n"
               "    for e in validator.iter_errors(json.load(open(name))):\n"
               "        path = '/' + '/'.join(str(p) for p in e.absolute_path)\n"
               "        print(name, path, e.message)\n"
               "        bad += 1\n"
               "sys.exit(1 if bad else 0)\n");
    std::string command = "python3 '" + script.string() + "' '" + schema.string() + "'";
    for (const auto& instance : instances)
    {
        command += " '" + instance.string() + "'";
    }
    const auto out = scratch / "out.txt";
    command += " >'" + out.string() + "' 2>&1";
    const int status = std::system(command.c_str());
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    SchemaCheck result;
    result.output = read_text(out);
    result.available = code == 0 || code == 1;
    result.valid = code == 0;
    if (code != 0 && code != 1 && code != 77 && code != 127)
    {
        // The schema itself is broken (check_schema raised) or python failed: report, not skip.
        result.available = true;
    }
    return result;
}

}  // namespace citylod::testing
