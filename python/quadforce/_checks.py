"""The checks of the package's Python arguments, one function per kind of argument, used by every
entry point that takes one (numbers go through the extension's one reader, inputs.cpp):

    integer(value, name, low, high)   num_envs, seed: an exact int in [low, high]
    text(value, name)                 a name or path handed to C++: a str without NUL
    key(value, name)                  a scenario key of set= or params=: text() without '='

Each raises TypeError (wrong kind) or ValueError (wrong value) whose message begins with the
argument's name and says what was expected.
"""

import operator as _operator

import numpy as _np


def integer(value, name, low, high):
    """value as an int in [low, high]: a Python int or numpy integer, never a bool, a float
    (not even 3.0: an integral float is usually a computed size that went wrong) or a str."""
    if isinstance(value, (bool, _np.bool_)) or not hasattr(type(value), "__index__"):
        raise TypeError("{}: expected an int, got {} {!r}".format(name, type(value).__name__, value))
    number = _operator.index(value)
    if not low <= number <= high:
        raise ValueError("{}: expected an int in [{}, {}], got {}".format(name, low, high, number))
    return number


def text(value, name):
    """value as a str that C++ reads whole: a NUL would end it there (an error message that
    names a shorter name, a file opened under a shorter path), so it is refused, with the whole
    text in the message."""
    if not isinstance(value, str):
        raise TypeError("{}: expected a str, got {} {!r}".format(name, type(value).__name__, value))
    if "\0" in value:
        raise ValueError("{}: {!r} contains a NUL character".format(name, value))
    return value


def key(value, name):
    """A scenario key of set= or params=: the CLI's text is key=value, split at the first '=',
    so a key with '=' would name another key with another value."""
    text(value, name)
    if "=" in value:
        raise ValueError("{}: the scenario key {!r} contains '=' (a key is a dotted name such as "
                         "'vehicle.mass'; its value goes on the right)".format(name, value))
    return value
