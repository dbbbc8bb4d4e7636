"""Errors that reach the user: bad input (file, key, what is wrong)."""


def printable(text):
    """``text`` with its control (non-printable) characters escaped, ``\\x1b`` as the four
    characters: a name or message read from a file must not drive the terminal nor break a
    line."""
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii")
                   for c in text)


class ModelError(Exception):
    """Bad input: names the file, the key and what is wrong."""

    def __init__(self, key, message, file=None):
        self.key, self.message, self.file = key, message, file
        super().__init__(str(self))

    def __str__(self):
        where = f"{self.file}: " if self.file else ""
        text = f"{where}{self.key}: {self.message}" if self.key else f"{where}{self.message}"
        # one line: a quoted TOML key (or a file name) may hold newlines or other controls
        return printable(text)


class SolverError(RuntimeError):
    """A step failed to converge; carries the residual history."""

    def __init__(self, message, history, time=None):
        self.history, self.time, self.cuts = history, time, 0
        super().__init__(message)

    def describe(self):
        """One line for the user: the step's time, its cuts, the message, the residuals."""
        cut = f" (after halving the step {self.cuts} times)" if self.cuts else ""
        return (f"step at time {self.time:g} failed{cut}: {self}; residual history "
                + ", ".join(f"{h:.3e}" for h in self.history))
