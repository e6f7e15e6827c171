# (empty until this library lands)
