"""Back end: the folded IR -> C++ through the templates (codegen), and --emit exe (build)."""
