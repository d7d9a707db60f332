# Not a mapping: the whole document is one string.
just some text
