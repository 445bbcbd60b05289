"""The executables' ``main`` functions: command lines, exit codes, error lines."""
