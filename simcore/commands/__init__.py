"""CLI subcommands: each module defines `register(subparsers)` which adds its parser and sets
`func` (args -> exit code). `simcore.cli` imports the modules listed in `COMMANDS`. The
commands are thin layers over the library API (simcore.load, simulate, open_run, Run)."""

#: command module -> the subcommands it registers (the CLI loads only the module of the command given)
COMMANDS: dict[str, tuple[str, ...]] = {
    "run": ("run",), "playback": ("view", "export", "compare"), "stability": ("stability",),
    "frequency": ("linearize", "margins"), "montecarlo": ("montecarlo",), "boundary": ("boundary",),
    "tank": ("tank",), "modes": ("modes",), "validate": ("validate",), "kernels": ("compile",),
}


class UsageError(ValueError):
    """A bad command-line value found after parsing (message names the option)."""
