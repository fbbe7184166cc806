"""One module a command of `landtools` (landtools/cli.py); each has main(argv) -> exit status."""
