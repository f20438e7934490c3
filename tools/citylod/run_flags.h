#pragma once
// The inputs shared by `run` and `config` (and the cluster commands): a config file and/or flags,
// each flag an override of one config field, so a flag and the config always mean the same thing.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "citylod/config/load.h"

namespace citylod::cli
{

class RunFlags
{
public:
    void add_to(CLI::App& command);
    //! The config file (if any) with every given flag applied, validated.
    [[nodiscard]] Result<config::RunConfig> load() const;
    //! load(), then for the commands that process the city (\p for_run) also
    //! config::validate_for_run. A problem is logged as one line and gives nullopt: the command
    //! exits with kExitUsage.
    [[nodiscard]] std::optional<config::RunConfig> load_or_log(bool for_run) const;

private:
    [[nodiscard]] Result<std::vector<config::Override>> overrides() const;

    std::string config_file_;
    std::string input_;
    std::string out_;
    std::string split_;
    std::string footprints_;
    std::string id_field_;
    std::string crs_;
    std::vector<double> origin_;
    bool allow_local_ = false;
    int threads_ = 0;
    std::string lods_;
    std::vector<std::string> formats_;
    std::string glb_compression_;
    bool city_mesh_ = false;
    double memory_budget_mb_ = 0.0;
    double tile_cache_mb_ = 64.0;
    double time_limit_s_ = 0.0;
    double memory_limit_mb_ = 0.0;
    bool no_fallback_gh_ = false;
    std::string metric_;
    bool no_filter_ = false;
    bool no_regularize_ = false;
    std::vector<std::string> tiles_;
    std::vector<double> bbox_;
    std::vector<std::string> set_;

    struct Flag
    {
        CLI::Option* option;
        std::string pointer;
        std::function<nlohmann::json()> value;
    };
    std::vector<Flag> flags_;
};

}  // namespace citylod::cli
