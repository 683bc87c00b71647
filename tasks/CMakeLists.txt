# tasks plugins are added here as they land (see README.md, layout).
