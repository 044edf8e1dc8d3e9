/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | foam-bulk: bulk solids in OpenFOAM
   \\    /   O peration     |
    \\  /    A nd           | Built against OpenFOAM v1912 (openfoam.com)
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    GNU General Public License v3 or later, as OpenFOAM.

Class
    Foam::bulkTractionDisplacementFvPatchVectorField

Description
    A given traction on the surface of the bulk solid for the displacement D
    of bulkStressFoam; traction-free (the free surface of the fill) by
    default:

    \f[ \sigma\cdot n = t - p_s n \f]

    with t the traction [Pa, vector] and p_s a surcharge pressure [Pa,
    compressive positive]. As solidDisplacementFoam's tractionDisplacement
    it corrects the normal gradient each update by the traction's
    mismatch over the implicit stiffness impK of the solver,
    gradient += (t - p_s n - sigma.n)/impK, so the condition holds at
    convergence.

Usage
    \table
        Property     | Description                          | Required | Default
        traction     | traction [Pa] (vector field)         | no       | 0
        pressure     | surcharge pressure [Pa] (scalar field) | no     | 0
        sigmaName    | stress field (tension positive) [Pa] | no       | sigma
        KName        | implicit stiffness field [Pa]        | no       | impK
    \endtable

    Example in 0/D:
    \verbatim
    top
    {
        type        bulkTractionDisplacement;
        value       uniform (0 0 0);
    }
    \endverbatim

SourceFiles
    bulkTractionDisplacementFvPatchVectorField.C

\*---------------------------------------------------------------------------*/

#ifndef bulkTractionDisplacementFvPatchVectorField_H
#define bulkTractionDisplacementFvPatchVectorField_H

#include "fixedGradientFvPatchFields.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
           Class bulkTractionDisplacementFvPatchVectorField Declaration
\*---------------------------------------------------------------------------*/

class bulkTractionDisplacementFvPatchVectorField
:
    public fixedGradientFvPatchVectorField
{
    // Private data

        //- Traction [Pa]
        vectorField traction_;

        //- Surcharge pressure [Pa]
        scalarField pressure_;

        //- Name of the stress field
        word sigmaName_;

        //- Name of the implicit stiffness field
        word KName_;

        //- Time index of the last update: one update per iteration
        label curTimeIndex_;


public:

    //- Runtime type information
    TypeName("bulkTractionDisplacement");


    // Constructors

        //- Construct from patch and internal field
        bulkTractionDisplacementFvPatchVectorField
        (
            const fvPatch&,
            const DimensionedField<vector, volMesh>&
        );

        //- Construct from patch, internal field and dictionary
        bulkTractionDisplacementFvPatchVectorField
        (
            const fvPatch&,
            const DimensionedField<vector, volMesh>&,
            const dictionary&
        );

        //- Construct by mapping onto a new patch
        bulkTractionDisplacementFvPatchVectorField
        (
            const bulkTractionDisplacementFvPatchVectorField&,
            const fvPatch&,
            const DimensionedField<vector, volMesh>&,
            const fvPatchFieldMapper&
        );

        //- Construct as copy
        bulkTractionDisplacementFvPatchVectorField
        (
            const bulkTractionDisplacementFvPatchVectorField&
        );

        //- Construct and return a clone
        virtual tmp<fvPatchVectorField> clone() const
        {
            return tmp<fvPatchVectorField>
            (
                new bulkTractionDisplacementFvPatchVectorField(*this)
            );
        }

        //- Construct as copy setting internal field reference
        bulkTractionDisplacementFvPatchVectorField
        (
            const bulkTractionDisplacementFvPatchVectorField&,
            const DimensionedField<vector, volMesh>&
        );

        //- Construct and return a clone setting internal field reference
        virtual tmp<fvPatchVectorField> clone
        (
            const DimensionedField<vector, volMesh>& iF
        ) const
        {
            return tmp<fvPatchVectorField>
            (
                new bulkTractionDisplacementFvPatchVectorField(*this, iF)
            );
        }


    // Member Functions

        //- Map (and resize as needed) from self given a mapping object
        virtual void autoMap(const fvPatchFieldMapper&);

        //- Reverse map the given fvPatchField onto this fvPatchField
        virtual void rmap(const fvPatchVectorField&, const labelList&);

        //- Update the coefficients associated with the patch field
        virtual void updateCoeffs();

        //- Write
        virtual void write(Ostream&) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
