(define (problem house)
(:domain iRoPro)
(:objects
 posA posB posC posM - position
 obj1 - base
 obj2 - cube
 obj3 - roof)
(:init (clear obj1) (on obj1 posA) (clear obj2) (on obj2 posM)
 (clear obj3) (on obj3 posC) (clear posB)
 (not(clear posA)) (not(clear posM)) (not(clear posC))
 (flat obj1) (flat obj2) (thin obj2) (thin obj3)
 (stackable obj1 posA) (stackable obj1 posB) (stackable obj1 posC) (stackable obj1 posM)
 (stackable obj2 posA) (stackable obj2 posB) (stackable obj2 posC) (stackable obj2 posM)
 (stackable obj2 obj1)
 (stackable obj3 posA) (stackable obj3 posB) (stackable obj3 posC) (stackable obj3 posM)
 (stackable obj3 obj1) (stackable obj3 obj2)
 (flat posA) (flat posB) (flat posC) (flat posM))
(:goal (and (on obj1 posB) (on obj2 obj1) (on obj3 obj2)))
)
