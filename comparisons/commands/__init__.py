"""The sub-commands of `xcheck`, one module each, every one an `add_parser(subparsers)`,
`run(args) -> exit code` pair that comparisons.cli registers in one table (the timeline
command lives with its package: comparisons.timeline.command)."""
