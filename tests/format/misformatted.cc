int   misformatted( int x ){return x;}
