#include "view_server.hpp"

#include <fmt/format.h>

#include <chrono>
#include <thread>

#include "plumb/core/error.hpp"
#include "registry_flags.hpp"

namespace plumb::cli {

void add_view_flags(CLI::App& app, options::ViewSettings& settings) {
  const auto& reg = options::view_registry();
  // --view alone: the default address; the value is optional.
  add_registry_flag(app, settings, *reg.find("view"))->expected(0, 1);
  add_registry_flag(app, settings, *reg.find("view-any"));
}

std::unique_ptr<view::LiveServer> start_view(const options::ViewSettings& settings,
                                             std::function<std::string(double)> state_at) {
  if (!settings.enabled) {
    if (settings.any) throw InputError("--view-any: needs --view (the address it allows)");
    return nullptr;
  }
  view::ServerOptions so;
  if (!settings.address.empty()) so.endpoint = view::parse_endpoint(settings.address);
  so.allow_any = settings.any;
  so.state_at = std::move(state_at);
  auto server = std::make_unique<view::LiveServer>(std::move(so));
  fmt::print("view: {}\n", server->url());
  std::fflush(stdout);
  return server;
}

void serve_until(const view::LiveServer& server, const std::atomic<bool>& stop) {
  fmt::print("view: serving {} until Ctrl-C\n", server.url());
  std::fflush(stdout);
  while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

}  // namespace plumb::cli
