# Bundled plugins, one folder each, grouped by kind.
