# firmware: placeholder
