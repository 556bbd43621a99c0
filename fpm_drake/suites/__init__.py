"""Built-in batch suites (YAML); see fpm_drake.batch."""
