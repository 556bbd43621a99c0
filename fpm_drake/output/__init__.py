"""What fpm_drake writes to disk, and how it keeps a user's files safe.

:mod:`~fpm_drake.output.atomic` writes every file under a temporary name and
renames it into place, so an interrupted write keeps the old file;
:mod:`~fpm_drake.output.run_folder` decides which folders the tool may write a
run or a suite into, locks them and replaces only what it wrote itself.
"""
