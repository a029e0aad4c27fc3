"""The CLI's subcommands, one module each; ``dtcc.cli`` mounts them."""
