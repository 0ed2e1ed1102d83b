"""matpg: MAPLE and MATPG agents for multi-task continuous control."""
