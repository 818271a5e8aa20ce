"""The bridge: scenarios, solver adapters, metrics, verdicts, campaigns, reports and the CLI."""
