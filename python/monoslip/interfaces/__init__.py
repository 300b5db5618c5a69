"""Floor 6 (docs/architecture.md): scenario files, the command line, and every figure in one
namespace (``plots``)."""
