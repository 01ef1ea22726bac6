// chiaro — cooperative interruption (Ctrl-C / SIGTERM).
//
// install_interrupt_handlers() makes SIGINT and SIGTERM set a flag instead of killing the
// process; long loops poll interrupt_requested() between units of work, finish the unit,
// save what they have and exit with code 130. A second Ctrl-C kills at once.
#pragma once

namespace chiaro {

void install_interrupt_handlers();
bool interrupt_requested();
/// For tests and for library users who stop a run from another thread.
void request_interrupt();
void clear_interrupt();

}  // namespace chiaro
