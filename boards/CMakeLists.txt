# boards: placeholder
