"""Tools for look development that render no output: inspect, preview and tune."""
