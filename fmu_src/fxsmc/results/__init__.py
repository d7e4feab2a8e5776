"""What a run leaves: traces as CSV (traces), metrics, figures (plots), a run's three files
(output), the tube comparison against a reference (validate) and the golden traces (golden)."""
