"""What every command needs around the numbers: data folders, atomic files, executors, progress."""
