#pragma once
// A polite stop: SIGTERM (what schedulers send before preempting a job) and SIGINT (Ctrl-C) set a
// flag instead of killing the process, and long loops (training) poll it at safe points, save
// what they need to continue, and return. A second signal of either kind kills at once, so a
// stuck process can still be stopped.

namespace seqmatchnet {

// Installs the SIGTERM and SIGINT handlers that set the stop flag (idempotent).
void install_stop_handlers();

// Whether a stop was requested (by a signal or request_stop) since the process started.
bool stop_requested();

// The signal that requested the stop (SIGTERM, SIGINT), or 0 for request_stop / none.
int stop_signal();

// Requests a stop as a signal would (for tests and embedding programs).
void request_stop();

// Forgets a stop request (a program that handled one and goes on, e.g. a test).
void clear_stop_request();

}  // namespace seqmatchnet
