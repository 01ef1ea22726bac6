// chiaro CLI — cooperative interruption (Ctrl-C / SIGTERM).
//
// install_interrupt_handlers() makes SIGINT and SIGTERM request the CLI's CancelToken
// instead of killing the process; the long calls the CLI makes take interrupt_job(), stop
// within one unit of work, and the command saves what is complete and exits with code 130.
// A second Ctrl-C kills at once. Signal handling lives here only: the libraries never
// install handlers or read a process-wide flag.
#pragma once

#include "chiaro/core/context.h"

namespace chiaro::cli {

void install_interrupt_handlers();
/// A Job cancelled by Ctrl-C / SIGTERM (the token the handlers set; request() is
/// async-signal-safe: one lock-free store), with `progress` as its callback.
Job interrupt_job(ProgressFn progress = {});

}  // namespace chiaro::cli
