// plumb: calibrate inertial sensors without a turntable. A thin layer over the library:
// parse flags, call plumb::, print. Exit codes: see errors.hpp and the README.

#include <malloc.h>
#include <sys/mman.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string_view>

#include "commands.hpp"
#include "common.hpp"
#include "errors.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/atomic_file.hpp"
#include "report_output.hpp"

namespace {

// A command runs for tens of milliseconds to minutes and then exits: memory it frees is best
// kept for its next allocation rather than handed back to the kernel and faulted in again.
// Each fresh 4 KiB page costs a fault, about 10 us in a virtual machine, and a calibration
// touched some 2 700 of them (a quarter of its CPU time). So: one arena for every thread,
// blocks under 64 MiB from the heap (larger ones, hours of samples, still mapped apart), no
// trimming under 256 MiB, the heap grown 16 MiB at a time, and its first 32 MiB in huge pages
// where the kernel offers them on request (transparent_hugepage=madvise): one fault per 2 MiB.
// Pages are still only taken when touched. On XSens's calibration 2 700 faults became 500 and
// the CPU time fell from 93 to 68 ms; `apply` and `noise` gain 5 %, their memory as flat as
// before (README, Benchmarks).
void tune_allocator() {
  mallopt(M_ARENA_MAX, 1);
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_TOP_PAD, 16 << 20);
  constexpr std::size_t kHeap = 32u << 20, kHuge = 2u << 20;
  void* p = std::malloc(kHeap);
  if (p == nullptr) return;
  const auto first = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  madvise(reinterpret_cast<void*>(first), kHeap - kHuge, MADV_HUGEPAGE);  // advice: may fail
  std::free(p);
  // The heap below `first` cannot take huge pages (they are 2 MiB aligned): a block that fills
  // it, kept for ever and never touched (so it costs no memory), puts what follows above.
  const std::size_t head = first - reinterpret_cast<std::uintptr_t>(p);
  // volatile: a block never read is not optimised away.
  [[maybe_unused]] static void* volatile kept_head = nullptr;
  if (head > 64) kept_head = std::malloc(head - 32);
}

// The subcommands: only the one named first on the command line when it is one of them (each
// builds dozens of options and their checks, about a millisecond for all thirteen), else all of
// them, for the overview help and for CLI11's errors about an unknown command.
void add_commands(CLI::App& app, std::string_view first_arg) {
  struct Command {
    std::string_view name;
    void (*add)(CLI::App&);
  };
  static constexpr Command kCommands[] = {
      {"calibrate", plumb::cli::add_calibrate},
      {"apply", plumb::cli::add_apply},
      {"compare", plumb::cli::add_compare},
      {"inspect", plumb::cli::add_inspect},
      {"export", plumb::cli::add_export},
      {"simulate", plumb::cli::add_simulate},
      {"record", plumb::cli::add_record},
      {"noise", plumb::cli::add_noise},
      {"simulate-still", plumb::cli::add_simulate_still},
      {"plan", plumb::cli::add_plan},
      {"track", plumb::cli::add_track},
      {"history", plumb::cli::add_history},
      {"thermal", plumb::cli::add_thermal},
      {"view", plumb::cli::add_view},
  };
  for (const Command& c : kCommands)
    if (c.name == first_arg) {
      c.add(app);
      return;
    }
  for (const Command& c : kCommands) c.add(app);
}

}  // namespace

int main(int argc, char** argv) {
  tune_allocator();
  CLI::App app{"plumb: calibrate accelerometers, gyroscopes and magnetometers without a turntable"};
  app.set_version_flag("--version", std::string("plumb ") + PLUMB_VERSION);
  app.require_subcommand(1);
  add_commands(app, argc > 1 ? std::string_view(argv[1]) : std::string_view());
  plumb::cli::guard_output_flags(app);
  plumb::cli::remember_command_line(argc, argv);
  // An interrupted command leaves none of its temporary files behind.
  plumb::io::remove_temporary_files_on_signals();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "plumb: %s\n", e.what());
    return static_cast<int>(plumb::cli::ExitCode::kUsage);
  } catch (const plumb::Error& e) {
    std::fprintf(stderr, "plumb: %s\n", plumb::cli::message_of(e).c_str());
    return static_cast<int>(plumb::cli::exit_code_of(e));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plumb: internal error: %s\n", e.what());
    return static_cast<int>(plumb::cli::ExitCode::kInternal);
  }
  return 0;
}
