// Placeholder unit until the analyses land.
