#pragma once
// The live page's server as `record --view` and `plumb view` start it: the registry's view
// flags added to a subcommand, the server started on what they say, and its address printed.

#include <CLI/CLI.hpp>
#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "plumb/options/option_registry.hpp"
#include "plumb/view/live_server.hpp"

namespace plumb::cli {

/// Adds --view [ADDR:PORT] and --view-any to `app`, bound to `settings`.
void add_view_flags(CLI::App& app, options::ViewSettings& settings);

/// The server `settings` ask for, started, its URL printed ("view: http://127.0.0.1:PORT/");
/// null when --view was not given. Throws InputError (exit 2) for an address refused or in
/// use.
std::unique_ptr<view::LiveServer> start_view(const options::ViewSettings& settings,
                                             std::function<std::string(double)> state_at = {});

/// Waits, serving, until `stop` is set (Ctrl-C or SIGTERM), saying so once.
void serve_until(const view::LiveServer& server, const std::atomic<bool>& stop);

}  // namespace plumb::cli
