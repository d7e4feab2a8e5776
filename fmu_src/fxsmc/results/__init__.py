"""What a run leaves: traces as CSV (traces), metrics, figures (plots), a run's three files
(output), the tube comparison against a reference (validate), the golden traces (golden) and
the FMI cross-check submission (crosscheck)."""
