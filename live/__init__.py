"""The live view: a web page, served while a mission runs, of what the tree is doing and sees."""
