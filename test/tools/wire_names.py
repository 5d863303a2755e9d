#!/usr/bin/env python3
"""The names that exist on the wire, read from their one definition: the IDL constants
(idl/edgefly/msg/RelayStatus.idl RelayStatus_Constants::STATE_*, idl/edgefly/msg/MpcCommand.idl
MpcCommand_Constants::STATUS_*). C++ gets the same names from build/idl/names/edgefly/wire_names.hpp,
which CMake generates from the same lines.

  from wire_names import relay_state_names, command_status_names
  relay_state_names()      # ['WAIT', 'NOMINAL', 'COAST', 'FALLBACK', 'LAND', 'DISARMED'], index = value

  wire_names.py            # prints both tables (a check that the IDL parses)
"""
import os
import re
import sys

_IDL = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "idl", "edgefly", "msg")


def _names(idl_file, prefix):
    """Names of `const octet <prefix>NAME = N;` in idl_file, index = value; values must run 0, 1, 2, ..."""
    path = os.path.join(_IDL, idl_file)
    with open(path, encoding="utf-8") as f:
        found = re.findall(r"const\s+octet\s+" + prefix + r"([A-Z_]+)\s*=\s*(\d+)\s*;", f.read())
    if not found:
        raise ValueError(f"{path}: no 'const octet {prefix}NAME = N;' constants")
    names = [None] * len(found)
    for name, value in found:
        v = int(value)
        if v >= len(names) or names[v] is not None:
            raise ValueError(f"{path}: {prefix}{name} = {v}: the constants must be numbered 0 .. {len(found) - 1}, once each")
        names[v] = name
    return names


def relay_state_names():
    """RelayStatus.state names, index = value (the recorder's relay_status.csv and the relay's
    edgefly_relay_state gauge use these)."""
    return _names("RelayStatus.idl", "STATE_")


def command_status_names():
    """MpcCommand.status names, index = value."""
    return _names("MpcCommand.idl", "STATUS_")


if __name__ == "__main__":
    try:
        print("relay states:   " + " ".join(f"{i} {n}" for i, n in enumerate(relay_state_names())))
        print("command status: " + " ".join(f"{i} {n}" for i, n in enumerate(command_status_names())))
    except (OSError, ValueError) as e:
        print(f"wire_names: {e}", file=sys.stderr)
        sys.exit(1)
