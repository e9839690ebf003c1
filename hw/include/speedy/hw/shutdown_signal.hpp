#pragma once
// SIGINT / SIGTERM handling for programs that drive a real robot. The handler only sets a flag
// (nothing else is async-signal-safe); PioneerClient checks it on every nextStatus() and send() and
// then stops the robot, disables the motors and closes the connection. The interrupted wait returns
// at once (handlers are installed without SA_RESTART). A second signal of the same kind gets the
// default action, so a program stuck elsewhere can still be killed; the firmware watchdog then stops
// the robot within 2 s.

namespace speedy::hw {

// Installs the handlers for SIGINT and SIGTERM. Idempotent.
void installShutdownHandlers();

// True once SIGINT or SIGTERM arrived after installShutdownHandlers().
bool shutdownRequested();

// The signal that asked for the shutdown (SIGINT, SIGTERM), 0 if none.
int shutdownSignal();

// Forgets a request (for tests, and for programs that handled it and go on).
void clearShutdownRequest();

}  // namespace speedy::hw
