"""The subcommands of the seamantic CLI, one module each."""
