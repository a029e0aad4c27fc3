"""The typed IR: nodes, the policy DSL parser, type checker, JSON, and the interpreter."""
