#pragma once
/// @file
/// The threads plumb's stages hand work to. A stage that splits its work in two (two files read
/// at once, two model fits side by side) gives one half to a kept thread that is idle rather
/// than starting a thread for it: a calibration split its work a dozen times, and each new
/// thread cost its start, its stack's first pages (a fault each, about 10 us in a virtual
/// machine) and a place in the scheduler.

namespace plumb {

/// Starts the kept threads now rather than at the first stage that wants one, so that stage finds
/// them running. Optional; the command-line tool calls it first thing. Safe to call again, from
/// any thread, and in a child process after fork() (which gets threads of its own).
void start_worker_threads();

}  // namespace plumb
