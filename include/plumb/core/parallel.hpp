#pragma once
/// @file
/// The threads plumb's stages hand work to. A stage that splits its work in two (two files read
/// at once, two model fits side by side) gives one half to a kept thread that is idle rather
/// than starting a thread for it: a calibration splits its work several times, and each new
/// thread cost its start (about 0.3 ms in a virtual machine, where each of its stack's first
/// pages is a fault of some 10 us) before it ran.

namespace plumb {

/// Starts the kept threads now rather than at the first stage that wants one, so that stage finds
/// them running. Optional; the command-line tool calls it first thing. Safe to call again, from
/// any thread, and in a child process after fork() (which gets threads of its own).
void start_worker_threads();

}  // namespace plumb
