NAME='ladder'
