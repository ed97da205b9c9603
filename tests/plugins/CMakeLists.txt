# tests for plugins
