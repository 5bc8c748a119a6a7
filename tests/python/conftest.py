"""Set-up for the whole test session."""
import signal

# A shell that starts CI in the background leaves SIGINT ignored, and a Python child would keep
# it ignored: the Ctrl-C tests' runs would go on to their end. A handler here is reset to the
# default in every child at exec, so each child Python installs its own, as from a terminal.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
# The same for SIGTERM, which `swarmnav` handles as Ctrl-C only when it starts with the default.
if signal.getsignal(signal.SIGTERM) is signal.SIG_IGN:
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
