"""What leaves the package: figures, animations, files written whole or not at all, and
the command line.  The top layer: nothing below imports from here."""
