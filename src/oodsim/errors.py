"""User-facing errors: one clear line, exit code 2, no traceback."""


class UserError(Exception):
    """Bad input from a user (argument, scenario, chart or rule file).

    The message names the file/argument, the line or field, and what was expected.
    """

    exit_code = 2


class CommandRefused(UserError):
    """A user command that cannot be carried out now (already logged as a `refused` event); the run goes on."""
